# mstep stand-pose berkeley_humanoid.yaml, from its `home` keyframe: soles flat on the floor,
# CoM over their middle, knees bent 0.3 rad. (`home` stands with the CoM 2.1 cm behind the
# soles' middle, so a robot started there first moves 2 cm.) The description names this file.
robot: berkeley_humanoid.yaml
knee_bend: 0.3
qpos: [0,0,0.5582342122292596,1,0,0,0,-0.06459341558234992,0.09397220916412144,-0.06881153395527057,0.29999999999999993,-0.06056323152792053,0.11494690548952383,0.06217130113553784,-0.09056303221289289,-0.068523134509576,0.29999999999999993,-0.06061901003374984,-0.11077295383657006]
