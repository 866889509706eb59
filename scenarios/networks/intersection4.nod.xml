<?xml version="1.0" encoding="UTF-8"?>
<!-- intersection4: one signalised 4-way junction C, arms 250 m long (rotated at build time). -->
<nodes>
  <node id="C" x="0" y="0" type="traffic_light"/>
  <node id="N" x="0" y="250" type="priority"/>
  <node id="S" x="0" y="-250" type="priority"/>
  <node id="E" x="250" y="0" type="priority"/>
  <node id="W" x="-250" y="0" type="priority"/>
</nodes>
