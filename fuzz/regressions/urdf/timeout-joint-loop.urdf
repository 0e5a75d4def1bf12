<robot name="loop">
  <link name="base_link"/>
  <link name="link_1"/>
  <link name="tool0"/>
  <joint name="j1" type="revolute">
    <parent link="base_link"/><child link="link_1"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="j2" type="fixed">
    <parent link="link_1"/><child link="tool0"/>
  </joint>
  <joint name="j3" type="fixed">
    <parent link="tool0"/><child link="link_1"/>
  </joint>
</robot>
