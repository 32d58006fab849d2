<mujoco><worldbody><geom name="floor" type="plane" size="1 1 1" contype="1" conaffinity="0"/>
<body name="b" pos="0 0 1"><joint name="root" type="free"/><geom type="box" size="0.1 0.1 0.1"/></body></worldbody>
<keyframe><key name="init" qpos="0 0 1 1 0 0 0"/></keyframe></mujoco>
