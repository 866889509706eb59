<?xml version="1.0" encoding="UTF-8"?>
<!-- priority_pair: a main road W-A-B-E through two unsignalised (priority) junctions A and B, each with a side road
     north and south (rotated at build time). -->
<nodes>
  <node id="W" x="-300" y="0" type="priority"/>
  <node id="A" x="0" y="0" type="priority"/>
  <node id="B" x="250" y="0" type="priority"/>
  <node id="E" x="550" y="0" type="priority"/>
  <node id="AN" x="0" y="200" type="priority"/>
  <node id="AS" x="0" y="-200" type="priority"/>
  <node id="BN" x="250" y="200" type="priority"/>
  <node id="BS" x="250" y="-200" type="priority"/>
</nodes>
