<?xml version="1.0" encoding="UTF-8"?>
<!-- One lane per direction everywhere, so a left-turner shares its approach lane with straight traffic. The main road
     (priority 2) has right of way over the side roads (priority 1); its left-turners yield to oncoming main-road
     traffic at SUMO's internal waiting point inside the junction. 50 km/h main road, 40 km/h side roads. -->
<edges>
  <edge id="W2A" from="W" to="A" numLanes="1" speed="13.89" priority="2"/>
  <edge id="A2W" from="A" to="W" numLanes="1" speed="13.89" priority="2"/>
  <edge id="A2B" from="A" to="B" numLanes="1" speed="13.89" priority="2"/>
  <edge id="B2A" from="B" to="A" numLanes="1" speed="13.89" priority="2"/>
  <edge id="B2E" from="B" to="E" numLanes="1" speed="13.89" priority="2"/>
  <edge id="E2B" from="E" to="B" numLanes="1" speed="13.89" priority="2"/>
  <edge id="AN2A" from="AN" to="A" numLanes="1" speed="11.11" priority="1"/>
  <edge id="A2AN" from="A" to="AN" numLanes="1" speed="11.11" priority="1"/>
  <edge id="AS2A" from="AS" to="A" numLanes="1" speed="11.11" priority="1"/>
  <edge id="A2AS" from="A" to="AS" numLanes="1" speed="11.11" priority="1"/>
  <edge id="BN2B" from="BN" to="B" numLanes="1" speed="11.11" priority="1"/>
  <edge id="B2BN" from="B" to="BN" numLanes="1" speed="11.11" priority="1"/>
  <edge id="BS2B" from="BS" to="B" numLanes="1" speed="11.11" priority="1"/>
  <edge id="B2BS" from="B" to="BS" numLanes="1" speed="11.11" priority="1"/>
</edges>
