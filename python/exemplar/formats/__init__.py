"""What Exemplar's files and numbers are: the plan table codec (plan_table), the
firmware's codes generated from fw_codes.h at build time (fw_codes), the robot
description (urdf: joints, limits, visuals, forward kinematics), the
demonstration and scene readers (demonstration) rotations (geometry) and the one plan upload id rule (upload_id)."""
