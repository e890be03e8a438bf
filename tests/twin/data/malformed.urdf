<?xml version="1.0"?>
<robot name="malformed">
  <link name="base">
  <link name="arm"/>
</robot>
