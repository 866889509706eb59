<?xml version="1.0" encoding="UTF-8"?>
<!-- arterial: corridor A - J1 - J2 - J3 - B along x (rotated at build time), side streets north/south. -->
<nodes>
  <node id="A" x="0" y="0" type="priority"/>
  <node id="J1" x="400" y="0" type="traffic_light"/>
  <node id="J1n" x="400" y="150" type="priority"/>
  <node id="J1s" x="400" y="-150" type="priority"/>
  <node id="J2" x="800" y="0" type="traffic_light"/>
  <node id="J2n" x="800" y="150" type="priority"/>
  <node id="J2s" x="800" y="-150" type="priority"/>
  <node id="J3" x="1200" y="0" type="traffic_light"/>
  <node id="J3n" x="1200" y="150" type="priority"/>
  <node id="J3s" x="1200" y="-150" type="priority"/>
  <node id="B" x="1600" y="0" type="priority"/>
</nodes>
