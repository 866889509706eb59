<?xml version="1.0" encoding="UTF-8"?>
<!-- Lane-to-lane connections: right turns only from lane 0, straight from lanes 0 and 1, left turns only from
     lane 2. Cars that enter on the wrong lane must change lanes on the approach (real lane changes, no
     netgenerate turn-lane split). No other connections exist (no u-turns). -->
<connections>
  <connection from="W2C" to="C2S" fromLane="0" toLane="0"/>
  <connection from="W2C" to="C2E" fromLane="0" toLane="0"/>
  <connection from="W2C" to="C2E" fromLane="1" toLane="1"/>
  <connection from="W2C" to="C2N" fromLane="2" toLane="1"/>
  <connection from="E2C" to="C2N" fromLane="0" toLane="0"/>
  <connection from="E2C" to="C2W" fromLane="0" toLane="0"/>
  <connection from="E2C" to="C2W" fromLane="1" toLane="1"/>
  <connection from="E2C" to="C2S" fromLane="2" toLane="1"/>
  <connection from="N2C" to="C2W" fromLane="0" toLane="0"/>
  <connection from="N2C" to="C2S" fromLane="0" toLane="0"/>
  <connection from="N2C" to="C2S" fromLane="1" toLane="1"/>
  <connection from="N2C" to="C2E" fromLane="2" toLane="1"/>
  <connection from="S2C" to="C2E" fromLane="0" toLane="0"/>
  <connection from="S2C" to="C2N" fromLane="0" toLane="0"/>
  <connection from="S2C" to="C2N" fromLane="1" toLane="1"/>
  <connection from="S2C" to="C2W" fromLane="2" toLane="1"/>
</connections>
