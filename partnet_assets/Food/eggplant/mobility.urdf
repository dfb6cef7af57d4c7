<?xml version="1.0" ?>
<robot name="eggplant">
	<link name="base"/>
	<link name="link_0">
		<visual name="body-0">
			<origin xyz="0 0 0"/>
			<geometry>
				<mesh filename="textured_objs/original-0.obj"/>
			</geometry>
		</visual>
		<collision>
			<origin xyz="0 0 0"/>
			<geometry>
				<mesh filename="textured_objs/original-0.obj"/>
			</geometry>
		</collision>
	</link>
	<joint name="joint_0" type="fixed">
		<origin xyz="0 0 0"/>
		<axis xyz="1 0 0"/>
		<child link="link_0"/>
		<parent link="base"/>
	</joint>
</robot>
