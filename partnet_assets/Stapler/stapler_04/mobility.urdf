<?xml version="1.0" ?>
<robot name="stapler_04">
	<link name="base"/>
	<link name="link_0">
		<visual name="base-0">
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
	<link name="link_1">
		<visual name="lid-1">
			<origin xyz="0 0 0"/>
			<geometry>
				<mesh filename="textured_objs/original-1.obj"/>
			</geometry>
		</visual>
		<collision>
			<origin xyz="0 0 0"/>
			<geometry>
				<mesh filename="textured_objs/original-1.obj"/>
			</geometry>
		</collision>
	</link>
	<joint name="joint_0" type="fixed">
		<origin xyz="0 0 0"/>
		<axis xyz="1 0 0"/>
		<child link="link_0"/>
		<parent link="base"/>
	</joint>
	<joint name="joint_1" type="revolute">
		<origin xyz="-0.067365743739 0 0.016"/>
		<axis xyz="0 -1 0"/>
		<child link="link_1"/>
		<parent link="link_0"/>
		<limit lower="0" upper="0.6"/>
	</joint>
</robot>
