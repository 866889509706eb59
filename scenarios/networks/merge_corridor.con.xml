<?xml version="1.0" encoding="UTF-8"?>
<!-- Every lane-to-lane connection: the ramp feeds the acceleration lane (lane 0), the corridor's lanes shift up by
     one; at D the acceleration lane has no connection on (it ends), so its cars must change left before it does. -->
<connections>
  <connection from="A_M1" to="M1_D1" fromLane="0" toLane="1"/>
  <connection from="A_M1" to="M1_D1" fromLane="1" toLane="2"/>
  <connection from="R1_M1" to="M1_D1" fromLane="0" toLane="0"/>
  <connection from="M1_D1" to="D1_M2" fromLane="1" toLane="0"/>
  <connection from="M1_D1" to="D1_M2" fromLane="2" toLane="1"/>
  <connection from="D1_M2" to="M2_D2" fromLane="0" toLane="1"/>
  <connection from="D1_M2" to="M2_D2" fromLane="1" toLane="2"/>
  <connection from="R2_M2" to="M2_D2" fromLane="0" toLane="0"/>
  <connection from="M2_D2" to="D2_B" fromLane="1" toLane="0"/>
  <connection from="M2_D2" to="D2_B" fromLane="2" toLane="1"/>
</connections>
