<?xml version="1.0"?>
<!--
  uavplan's motorglider: an idealised two-blade fixed-pitch propeller of 1.8 m. C_THRUST falls
  with the advance ratio J as a cruise propeller's does; C_POWER is C_THRUST * J / 0.8 from
  J = 0.4 on, so the efficiency J * CT / CP is 0.8 over the whole working range (J 0.5 to 1.4
  between sea level and 10 km at 45 m/s); below J = 0.4 the power coefficient stays flat (the
  static end). The motor's speed follows the power asked of it, as an electric drive's does.
-->
<propeller name="uavplan idealised propeller, 1.8 m">
  <ixx> 0.35 </ixx>
  <diameter unit="IN"> 70.87 </diameter>
  <numblades> 2 </numblades>
  <gearratio> 1.0 </gearratio>
  <table name="C_THRUST" type="internal">
    <tableData>
      0.0   0.1000
      0.2   0.0970
      0.4   0.0920
      0.6   0.0850
      0.8   0.0770
      1.0   0.0680
      1.2   0.0580
      1.4   0.0470
      1.6   0.0350
      1.8   0.0220
      2.0   0.0080
    </tableData>
  </table>
  <table name="C_POWER" type="internal">
    <tableData>
      0.0   0.0460
      0.2   0.0460
      0.4   0.0460
      0.6   0.0638
      0.8   0.0770
      1.0   0.0850
      1.2   0.0870
      1.4   0.0823
      1.6   0.0700
      1.8   0.0495
      2.0   0.0200
    </tableData>
  </table>
</propeller>
