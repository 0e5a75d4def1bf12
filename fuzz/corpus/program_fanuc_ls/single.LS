/PROG  NDE_SAMPLE
/ATTR
OWNER		= MNEDITOR;
COMMENT		= "nde5d";
PROG_SIZE	= 0;
FILE_NAME	= ;
VERSION		= 0;
LINE_COUNT	= 19;
MEMORY_SIZE	= 0;
PROTECT		= READ_WRITE;
TCD:  STACK_SIZE	= 0,
      TASK_PRIORITY	= 50,
      TIME_SLICE	= 0,
      BUSY_LAMP_OFF	= 0,
      ABORT_REQUEST	= 0,
      PAUSE_REQUEST	= 0;
DEFAULT_GROUP	= 1,*,*,*,*;
CONTROL_CODE	= 00000000 00000000;
/MN
   1:  UFRAME_NUM=2 ;
   2:  UTOOL_NUM=3 ;
   3:  DO[7]=OFF ;
   4:J P[1] 20% FINE    ;
   5:L P[2] 100mm/sec FINE    ;
   6:L P[3] 50mm/sec FINE    ;
   7:  DO[7]=ON ;
   8:L P[4] 50mm/sec CNT100    ;
   9:L P[5] 50mm/sec FINE    ;
  10:  DO[7]=OFF ;
  11:L P[6] 100mm/sec CNT50    ;
  12:J P[7] 20% CNT100    ;
  13:L P[8] 100mm/sec FINE    ;
  14:L P[9] 50mm/sec FINE    ;
  15:  DO[7]=ON ;
  16:L P[10] 50mm/sec FINE    ;
  17:  DO[7]=OFF ;
  18:L P[11] 100mm/sec CNT50    ;
  19:J P[12] 20% FINE    ;
/POS
P[1]{
   GP1:
	UF : 2, UT : 3,		CONFIG : 'N U T, 0, 0, 0',
	X =   600.000  mm,	Y =     0.000  mm,	Z =   500.000  mm,
	W =   180.000 deg,	P =     0.000 deg,	R =     0.000 deg
};
P[2]{
   GP1:
	UF : 2, UT : 3,		CONFIG : 'N U T, 0, 0, 0',
	X =   400.000  mm,	Y =   -50.000  mm,	Z =   150.000  mm,
	W =   180.000 deg,	P =     0.000 deg,	R =     0.000 deg
};
P[3]{
   GP1:
	UF : 2, UT : 3,		CONFIG : 'N U T, 0, 0, 0',
	X =   400.000  mm,	Y =   -50.000  mm,	Z =   100.000  mm,
	W =   180.000 deg,	P =     0.000 deg,	R =     0.000 deg
};
P[4]{
   GP1:
	UF : 2, UT : 3,		CONFIG : 'N U T, 0, 0, 0',
	X =   410.000  mm,	Y =   -50.000  mm,	Z =   100.000  mm,
	W =   180.000 deg,	P =     0.000 deg,	R =     0.000 deg
};
P[5]{
   GP1:
	UF : 2, UT : 3,		CONFIG : 'N U T, 0, 0, 0',
	X =   420.000  mm,	Y =   -50.000  mm,	Z =   100.000  mm,
	W =   180.000 deg,	P =     0.000 deg,	R =     0.000 deg
};
P[6]{
   GP1:
	UF : 2, UT : 3,		CONFIG : 'N U T, 0, 0, 0',
	X =   420.000  mm,	Y =   -50.000  mm,	Z =   150.000  mm,
	W =   180.000 deg,	P =     0.000 deg,	R =     0.000 deg
};
P[7]{
   GP1:
	UF : 2, UT : 3,		CONFIG : 'N U T, 0, 0, 0',
	X =   420.000  mm,	Y =    50.000  mm,	Z =   200.000  mm,
	W =   180.000 deg,	P =     0.000 deg,	R =     0.000 deg
};
P[8]{
   GP1:
	UF : 2, UT : 3,		CONFIG : 'F D B, 1, -1, 1',
	X =   420.250  mm,	Y =    55.500  mm,	Z =   150.000  mm,
	W =  -171.829 deg,	P =   -14.696 deg,	R =    -4.833 deg
};
P[9]{
   GP1:
	UF : 2, UT : 3,		CONFIG : 'F D B, 1, -1, 1',
	X =   420.250  mm,	Y =    55.500  mm,	Z =   100.125  mm,
	W =  -171.829 deg,	P =   -14.696 deg,	R =    -4.833 deg
};
P[10]{
   GP1:
	UF : 2, UT : 3,		CONFIG : 'F D B, 1, -1, 1',
	X =   410.250  mm,	Y =    55.500  mm,	Z =   100.125  mm,
	W =  -171.829 deg,	P =   -14.696 deg,	R =    -4.833 deg
};
P[11]{
   GP1:
	UF : 2, UT : 3,		CONFIG : 'F D B, 1, -1, 1',
	X =   410.250  mm,	Y =    55.500  mm,	Z =   150.000  mm,
	W =  -171.829 deg,	P =   -14.696 deg,	R =    -4.833 deg
};
P[12]{
   GP1:
	UF : 2, UT : 3,		CONFIG : 'N U T, 0, 0, 0',
	X =   600.000  mm,	Y =     0.000  mm,	Z =   500.000  mm,
	W =   180.000 deg,	P =     0.000 deg,	R =     0.000 deg
};
/END
