MODULE nde_sample
  ! nde5d: 12 targets; lengths mm, orientations quaternions [w,x,y,z]
  PERS tooldata tNde3 := [TRUE,[[0.000,10.000,150.000],[0.99219767,0.00000000,0.12467473,0.00000000]],[1.000,[0.000,5.000,75.000],[1,0,0,0],0,0,0]];
  PERS wobjdata wNde2 := [FALSE,TRUE,"",[[800.000,-200.000,50.000],[0.96891242,0.00000000,0.00000000,0.24740396]],[[0,0,0],[1,0,0,0]]];
  CONST speeddata vNdeScan := [50.000,500,5000,1000];
  CONST speeddata vNdeApproach := [100.000,500,5000,1000];
  CONST speeddata vNdeTransit := [250.000,500,5000,1000];
  CONST robtarget p1 := [[600.000,0.000,500.000],[0.00000000,1.00000000,0.00000000,0.00000000],[0,0,0,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  CONST robtarget p2 := [[400.000,-50.000,150.000],[0.00000000,1.00000000,0.00000000,0.00000000],[-1,0,-1,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  CONST robtarget p3 := [[400.000,-50.000,100.000],[0.00000000,1.00000000,0.00000000,0.00000000],[-1,0,-1,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  CONST robtarget p4 := [[410.000,-50.000,100.000],[0.00000000,1.00000000,0.00000000,0.00000000],[-1,0,-1,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  CONST robtarget p5 := [[420.000,-50.000,100.000],[0.00000000,1.00000000,0.00000000,0.00000000],[-1,0,-1,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  CONST robtarget p6 := [[420.000,-50.000,150.000],[0.00000000,1.00000000,0.00000000,0.00000000],[-1,0,-1,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  CONST robtarget p7 := [[420.000,50.000,200.000],[0.00000000,1.00000000,0.00000000,0.00000000],[0,0,0,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  CONST robtarget p8 := [[420.250,55.500,150.000],[0.06522015,-0.98877108,0.03261007,-0.13044030],[1,-3,2,7],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  CONST robtarget p9 := [[420.250,55.500,100.125],[0.06522015,-0.98877108,0.03261007,-0.13044030],[1,-3,2,7],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  CONST robtarget p10 := [[410.250,55.500,100.125],[0.06522015,-0.98877108,0.03261007,-0.13044030],[1,-3,2,7],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  CONST robtarget p11 := [[410.250,55.500,150.000],[0.06522015,-0.98877108,0.03261007,-0.13044030],[1,-3,2,7],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];
  CONST robtarget p12 := [[600.000,0.000,500.000],[0.00000000,1.00000000,0.00000000,0.00000000],[0,0,0,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];

  PROC main()
    ConfJ \On;
    ConfL \On;
    SetDO DO7, 0;
    MoveJ p1, vNdeTransit, fine, tNde3 \WObj:=wNde2;
    MoveL p2, vNdeApproach, fine, tNde3 \WObj:=wNde2;
    MoveL p3, vNdeScan, fine, tNde3 \WObj:=wNde2;
    SetDO DO7, 1;
    MoveL p4, vNdeScan, z1, tNde3 \WObj:=wNde2;
    MoveL p5, vNdeScan, fine, tNde3 \WObj:=wNde2;
    SetDO DO7, 0;
    MoveL p6, vNdeApproach, z5, tNde3 \WObj:=wNde2;
    MoveJ p7, vNdeTransit, z10, tNde3 \WObj:=wNde2;
    MoveL p8, vNdeApproach, fine, tNde3 \WObj:=wNde2;
    MoveL p9, vNdeScan, fine, tNde3 \WObj:=wNde2;
    SetDO DO7, 1;
    MoveL p10, vNdeScan, fine, tNde3 \WObj:=wNde2;
    SetDO DO7, 0;
    MoveL p11, vNdeApproach, z5, tNde3 \WObj:=wNde2;
    MoveJ p12, vNdeTransit, fine, tNde3 \WObj:=wNde2;
  ENDPROC
ENDMODULE
