<?xml version="1.0" encoding="UTF-8"?>
<!-- A 1.9 km one-way corridor with two on-ramps. Each ramp's lane runs on as an acceleration lane (M -> D, 350 m)
     that ends at D (a lane drop): ramp traffic must merge left into the corridor's right lane, the ego's. -->
<nodes>
  <node id="A" x="0" y="0" type="priority"/>
  <node id="R1" x="200" y="-70" type="priority"/>
  <node id="M1" x="400" y="0" type="priority"/>
  <node id="D1" x="750" y="0" type="priority"/>
  <node id="R2" x="950" y="-70" type="priority"/>
  <node id="M2" x="1150" y="0" type="priority"/>
  <node id="D2" x="1500" y="0" type="priority"/>
  <node id="B" x="1900" y="0" type="priority"/>
</nodes>
