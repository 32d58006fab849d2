<robot name="j"><link name="a"><inertial><mass value="1"/><origin xyz="0 0 1"/></inertial></link>
<link name="b"><collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision></link>
<link name="c"><collision><origin xyz="0 0.2 0" rpy="0 0 1.57"/><geometry><box size="0.1 0.1 0.1"/></geometry></collision><visual><geometry><mesh filename="x.stl"/></geometry></visual></link>
<link name="d"><collision><geometry><cylinder radius="0.1" length="0.2"/></geometry></collision></link>
<joint name="p" type="prismatic"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="-0.1" upper="0.1" effort="1" velocity="1"/></joint>
<joint name="f" type="floating"><parent link="a"/><child link="c"/></joint>
<joint name="q" type="planar"><parent link="a"/><child link="d"/><axis xyz="0 0 1"/></joint>
</robot>
