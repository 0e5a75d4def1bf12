/PROG  NDE_SAMPLE_002
/ATTR
OWNER		= MNEDITOR;
COMMENT		= "nde5d";
PROG_SIZE	= 0;
FILE_NAME	= ;
VERSION		= 0;
LINE_COUNT	= 9;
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
   3:L P[1] 100mm/sec FINE    ;
   4:L P[2] 50mm/sec FINE    ;
   5:  DO[7]=ON ;
   6:L P[3] 50mm/sec FINE    ;
   7:  DO[7]=OFF ;
   8:L P[4] 100mm/sec CNT50    ;
   9:J P[5] 20% FINE    ;
/POS
P[1]{
   GP1:
	UF : 2, UT : 3,		CONFIG : 'F D B, 1, -1, 1',
	X =   420.250  mm,	Y =    55.500  mm,	Z =   150.000  mm,
	W =  -171.829 deg,	P =   -14.696 deg,	R =    -4.833 deg
};
P[2]{
   GP1:
	UF : 2, UT : 3,		CONFIG : 'F D B, 1, -1, 1',
	X =   420.250  mm,	Y =    55.500  mm,	Z =   100.125  mm,
	W =  -171.829 deg,	P =   -14.696 deg,	R =    -4.833 deg
};
P[3]{
   GP1:
	UF : 2, UT : 3,		CONFIG : 'F D B, 1, -1, 1',
	X =   410.250  mm,	Y =    55.500  mm,	Z =   100.125  mm,
	W =  -171.829 deg,	P =   -14.696 deg,	R =    -4.833 deg
};
P[4]{
   GP1:
	UF : 2, UT : 3,		CONFIG : 'F D B, 1, -1, 1',
	X =   410.250  mm,	Y =    55.500  mm,	Z =   150.000  mm,
	W =  -171.829 deg,	P =   -14.696 deg,	R =    -4.833 deg
};
P[5]{
   GP1:
	UF : 2, UT : 3,		CONFIG : 'N U T, 0, 0, 0',
	X =   600.000  mm,	Y =     0.000  mm,	Z =   500.000  mm,
	W =   180.000 deg,	P =     0.000 deg,	R =     0.000 deg
};
/END
