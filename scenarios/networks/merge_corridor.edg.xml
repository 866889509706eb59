<?xml version="1.0" encoding="UTF-8"?>
<!-- Corridor: 2 lanes at 80 km/h; between a ramp's merge point M and its drop D, 3 lanes (350 m; lane 0 = the acceleration
     lane). Ramps: 1 lane at 60 km/h. -->
<edges>
  <edge id="A_M1" from="A" to="M1" numLanes="2" speed="22.22" priority="3"/>
  <edge id="R1_M1" from="R1" to="M1" numLanes="1" speed="16.67" priority="1"/>
  <edge id="M1_D1" from="M1" to="D1" numLanes="3" speed="22.22" priority="3"/>
  <edge id="D1_M2" from="D1" to="M2" numLanes="2" speed="22.22" priority="3"/>
  <edge id="R2_M2" from="R2" to="M2" numLanes="1" speed="16.67" priority="1"/>
  <edge id="M2_D2" from="M2" to="D2" numLanes="3" speed="22.22" priority="3"/>
  <edge id="D2_B" from="D2" to="B" numLanes="2" speed="22.22" priority="3"/>
</edges>
