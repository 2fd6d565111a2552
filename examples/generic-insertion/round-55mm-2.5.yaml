# A held-out variant of the generalist insertion model (models/generic-insertion-forces): the
# built-in peg-in-hole with a 55 mm cylinder in a round hole with 2.5 mm of clearance per
# side. Neither its width nor its clearance was recorded for the model (it learned 40 and 60 mm,
# 1.5 and 3 mm): tasktune evaluate models/generic-insertion-forces --sim --task THIS_FILE
name: generic-insertion-round-55mm-2.5
description: Pick a 55 mm cylinder and insert it into a round hole with 2.5 mm of clearance per side.

objects:
  peg:
    shape: cylinder
    radius: 0.0275
    height: 0.10
    mass: 0.2
    position: [0.5, -0.15]
  hole:
    shape: hole
    radius: 0.03
    profile: round
    depth: 0.07
    position: [0.5, 0.15]
    friction: 0.3

parameters:            # metres
  grasp.x:  {default: 0.0,   low: -0.04, high: 0.04, delta_max: 0.01}
  grasp.y:  {default: 0.0,   low: -0.04, high: 0.04, delta_max: 0.01}
  grasp.z:  {default: 0.085, low: 0.05,  high: 0.12, delta_max: 0.01}
  insert.x: {default: 0.0,   low: -0.04, high: 0.04, delta_max: 0.01}
  insert.y: {default: 0.0,   low: -0.04, high: 0.04, delta_max: 0.01}
  insert.z: {default: 0.10,  low: 0.07,  high: 0.16, delta_max: 0.01}

actions:
  - name: object_peg_in_hole
    object: peg
    target: hole
    skills:
      - {skill: move_to, name: approach_grasp, frame: peg, offset: [grasp.x, grasp.y, grasp.z], approach: 0.06}
      - {skill: gripper, name: close, command: close, force: 40}
      - {skill: move_to, name: move_above_hole, frame: hole, offset: [insert.x, insert.y, insert.z]}
      # The gripper must get within 5 cm of the opening (peg at least 3.5 cm deep), else the peg
      # jammed on the rim and is not released there.
      - {skill: tactile, name: insert, direction: [0, 0, -1], speed: 0.1, force_limit: 10, max_distance: 0.15,
         depth_check: {frame: hole, max_height: 0.05}}
      - {skill: gripper, name: release, command: open}
      - {skill: move_to, name: retreat, frame: tcp, offset: [0.0, 0.0, 0.05]}

reward: eq6

scenario:
  vision_object: peg
  vision_error: 0.005          # detected peg pose = true pose + U(-5 mm, 5 mm) per axis
  programming_error:           # programmed defaults = defaults + U(-e, e)
    grasp.x: 0.015
    grasp.y: 0.015
    grasp.z: 0.01
    insert.x: 0.01
    insert.y: 0.01
    insert.z: 0.02

# Wrist force/torque histories of the grasp and of the insertion, and the grid recordings of the
# force models (`tasktune record grasp|insertion|peg-in-hole`). Offsets are relative to the correct
# position: each is realised by moving the true object, the robot executing the nominal parameters.
forces:
  phases:
    grasp: [approach_grasp, close, move_above_hole]   # ends at rest above the hole, the peg in hand
    insertion: [insert]
  length: 64
  recordings:
    grasp:
      axes: [{parameter: grasp.x, object: peg, axis: x}, {parameter: grasp.y, object: peg, axis: y}]
      phases: [grasp]
      points: 40                 # 1 mm apart: -19.5 ... +19.5 mm
    insertion:
      axes: [{parameter: insert.x, object: hole, axis: x}, {parameter: insert.y, object: hole, axis: y}]
      phases: [insertion]
      points: 40
    peg-in-hole:
      axes: [{parameter: grasp.x, object: peg, axis: x}, {parameter: grasp.y, object: peg, axis: y},
             {parameter: insert.x, object: hole, axis: x}, {parameter: insert.y, object: hole, axis: y}]
      phases: [grasp, insertion]
      points: 8                  # 5 mm apart: -17.5 ... +17.5 mm
      errors: [peg]              # the vision error of the paper: the peg's
