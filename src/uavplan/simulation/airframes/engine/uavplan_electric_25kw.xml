<?xml version="1.0"?>
<!--
  uavplan's motorglider: each of its two motors. An electric motor gives its power at any height (no
  air-breathing lapse), which is what lets one airframe fly the competition's 0-10 km field.
-->
<electric_engine name="uavplan electric motor, 25 kW">
  <power unit="WATTS"> 25000.0 </power>
</electric_engine>
