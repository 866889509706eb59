<?xml version="1.0" encoding="UTF-8"?>
<!-- Corridor: 3 lanes per direction, 60 km/h; side streets: 1 lane per direction, 40 km/h. -->
<edges>
  <edge id="A_J1" from="A" to="J1" numLanes="3" speed="16.67"/>
  <edge id="J1_A" from="J1" to="A" numLanes="3" speed="16.67"/>
  <edge id="J1_J2" from="J1" to="J2" numLanes="3" speed="16.67"/>
  <edge id="J2_J1" from="J2" to="J1" numLanes="3" speed="16.67"/>
  <edge id="J2_J3" from="J2" to="J3" numLanes="3" speed="16.67"/>
  <edge id="J3_J2" from="J3" to="J2" numLanes="3" speed="16.67"/>
  <edge id="J3_B" from="J3" to="B" numLanes="3" speed="16.67"/>
  <edge id="B_J3" from="B" to="J3" numLanes="3" speed="16.67"/>
  <edge id="J1n_J1" from="J1n" to="J1" numLanes="1" speed="11.11"/>
  <edge id="J1_J1n" from="J1" to="J1n" numLanes="1" speed="11.11"/>
  <edge id="J1s_J1" from="J1s" to="J1" numLanes="1" speed="11.11"/>
  <edge id="J1_J1s" from="J1" to="J1s" numLanes="1" speed="11.11"/>
  <edge id="J2n_J2" from="J2n" to="J2" numLanes="1" speed="11.11"/>
  <edge id="J2_J2n" from="J2" to="J2n" numLanes="1" speed="11.11"/>
  <edge id="J2s_J2" from="J2s" to="J2" numLanes="1" speed="11.11"/>
  <edge id="J2_J2s" from="J2" to="J2s" numLanes="1" speed="11.11"/>
  <edge id="J3n_J3" from="J3n" to="J3" numLanes="1" speed="11.11"/>
  <edge id="J3_J3n" from="J3" to="J3n" numLanes="1" speed="11.11"/>
  <edge id="J3s_J3" from="J3s" to="J3" numLanes="1" speed="11.11"/>
  <edge id="J3_J3s" from="J3" to="J3s" numLanes="1" speed="11.11"/>
</edges>
