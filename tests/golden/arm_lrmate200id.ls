/PROG  FANUC_CELL
/ATTR
OWNER		= MNEDITOR;
COMMENT		= "robtest";
PROG_SIZE	= 0;
CREATE		= DATE 00-01-01  TIME 00:00:00;
MODIFIED	= DATE 00-01-01  TIME 00:00:00;
FILE_NAME	= ;
VERSION		= 0;
LINE_COUNT	= 7;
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
   1:  ! robtest: 3 moves ;
   2:  UFRAME_NUM=0 ;
   3:  UTOOL_NUM=1 ;
   4:  J P[1] 20% FINE ;
   5:  L P[2] 500mm/sec FINE ;
   6:  L P[3] 250mm/sec FINE ;
   7:  L P[4] 500mm/sec FINE ;
/POS
P[1]{
   GP1:
	UF : 0, UT : 1,
	J1= 0.000000 deg,	J2= 10.000000 deg,	J3= 0.000000 deg,
	J4= 0.000000 deg,	J5= -60.000000 deg,	J6= 0.000000 deg
};
P[2]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 0',
	X = 547.474 mm,	Y = 125.896 mm,	Z = 76.626 mm,
	W = 157.330590 deg,	P = -23.956773 deg,	R = 20.364476 deg
};
P[3]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'N U T, 0, 0, 1',
	X = 531.114 mm,	Y = -137.103 mm,	Z = 161.823 mm,
	W = 145.051750 deg,	P = 25.445159 deg,	R = 152.460585 deg
};
P[4]{
   GP1:
	UF : 0, UT : 1,		CONFIG : 'F U T, 0, 0, 0',
	X = 665.820 mm,	Y = -94.959 mm,	Z = 111.473 mm,
	W = 82.617817 deg,	P = -52.100743 deg,	R = 92.912596 deg
};
/END
