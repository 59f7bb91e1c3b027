<?xml version="1.0"?>
<!-- Two links, one joint, no geometry at all: `recede spherize` and `recede validate` refuse it. -->
<robot name="bare">
  <link name="base"/>
  <link name="arm"/>
  <joint name="j" type="revolute">
    <parent link="base"/>
    <child link="arm"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/>
  </joint>
</robot>
