# An ablation of BOBYQA's first radius on the assembly: src/tasktune/tasks/assembly.yaml with rhobeg 2.0 x
# delta_max in place of 1.0, nothing else changed. Its Table 3 rows: benchmarks/results/optimizers-assembly-rhobeg-2.0
# (tasktune bench optimizers --task examples/bobyqa-radius/assembly-rhobeg-2.0.yaml --runs 20 --budget 200 --optimizers bobyqa:stages
#  --out benchmarks/results/optimizers-assembly-rhobeg-2.0).
#
# The paper's multi-action task (sections III-C1 and IV-D, Figure 4): a chain of insertions, each
# pairing with 2 mm of clearance in total (1 mm per side across the flats).
#   holder (A): fixed, a square cavity 52 mm across, 20 mm deep
#   container (B): the container bottom, 50 mm square outside, a hexagonal cavity 32 mm across flats
#   hexagon (C): the internal object, a hexagonal prism 30 mm across flats, 60 mm tall
#   lid (D): a cap closing B, 62 mm square outside, a square cavity 52 mm across, resting on C
# Frames: a part's frame is the centre of its base on the table (a lid's: of its rim); the holder's
# is the centre of its opening. A target that moves (the container after action 1) is taken where it
# stands when the action starts. Every part has its own localization error.
name: assembly
description: Insert the container bottom into the holder, place the hexagon into it, and close it with the lid.

objects:
  holder:
    shape: hole
    profile: square
    radius: 0.026              # half the cavity's width: 1 mm per side around the container
    depth: 0.02
    wall: 0.02
    position: [0.5, 0.15]
    friction: 0.3
  container:
    shape: container
    width: 0.05
    height: 0.042
    cavity_profile: hexagon
    cavity_width: 0.032        # across flats: 1 mm per side around the hexagon
    floor: 0.005
    mass: 0.1
    friction: 0.5
    position: [0.40, -0.14]
    color: [0.25, 0.55, 0.75, 1.0]
  hexagon:
    shape: prism
    profile: hexagon
    width: 0.03
    height: 0.06
    mass: 0.1
    position: [0.55, -0.14]
    color: [0.85, 0.55, 0.15, 1.0]
  lid:
    shape: container
    width: 0.062
    height: 0.037
    cavity_profile: square
    cavity_width: 0.052        # 1 mm per side around the container
    floor: 0.006
    opening: down
    mass: 0.08
    position: [0.62, 0.0]
    color: [0.3, 0.7, 0.35, 1.0]

# Metres; grasp relative to the part's detected frame, insert to the target's. The z bounds keep a
# grasp on the part and the approach above the target: with the highest grasp the held part's base
# still clears the target's rim by 3 mm. Lower, the transport pressed the part into the rim, and
# eq. (6) rewarded that as closer than a clean jam (BOBYQA went there and stayed).
parameters:
  container.grasp.x:  {default: 0.0,   low: -0.04, high: 0.04, delta_max: 0.01}
  container.grasp.y:  {default: 0.0,   low: -0.04, high: 0.04, delta_max: 0.01}
  container.grasp.z:  {default: 0.032, low: 0.015, high: 0.04, delta_max: 0.01}
  container.insert.x: {default: 0.0,   low: -0.04, high: 0.04, delta_max: 0.01}
  container.insert.y: {default: 0.0,   low: -0.04, high: 0.04, delta_max: 0.01}
  container.insert.z: {default: 0.047, low: 0.043, high: 0.1,  delta_max: 0.01}
  hexagon.grasp.x:    {default: 0.0,   low: -0.04, high: 0.04, delta_max: 0.01}
  hexagon.grasp.y:    {default: 0.0,   low: -0.04, high: 0.04, delta_max: 0.01}
  hexagon.grasp.z:    {default: 0.05,  low: 0.035, high: 0.06, delta_max: 0.01}
  hexagon.insert.x:   {default: 0.0,   low: -0.04, high: 0.04, delta_max: 0.01}
  hexagon.insert.y:   {default: 0.0,   low: -0.04, high: 0.04, delta_max: 0.01}
  hexagon.insert.z:   {default: 0.107, low: 0.105, high: 0.16, delta_max: 0.01}
  lid.grasp.x:        {default: 0.0,   low: -0.04, high: 0.04, delta_max: 0.01}
  lid.grasp.y:        {default: 0.0,   low: -0.04, high: 0.04, delta_max: 0.01}
  lid.grasp.z:        {default: 0.027, low: 0.012, high: 0.035, delta_max: 0.01}
  lid.insert.x:       {default: 0.0,   low: -0.04, high: 0.04, delta_max: 0.01}
  lid.insert.y:       {default: 0.0,   low: -0.04, high: 0.04, delta_max: 0.01}
  lid.insert.z:       {default: 0.102, low: 0.08,  high: 0.15, delta_max: 0.01}

# BOBYQA's first steps span the errors a stage corrects: 1.0 x delta_max (10 mm), about twice a
# typical error per axis. On the benchmark's 20 scenarios BOBYQA by stages takes a median of 24
# executions [21, 26]; its default (5 mm) ties, 21 [21, 30] with a wider spread; 20 mm takes 28
# (benchmarks/results/optimizers-assembly-rhobeg-*, examples/bobyqa-radius/).
optimizers:
  bobyqa: {rhobeg: 2.0}

actions:
  # Picks re-aim: at the container's corner of the workspace PyBullet's IK settles 2 mm short of the
  # target (measured), and the pick 1 mm to -x of the nominal one was called unreachable.
  - name: insert_container
    object: container
    target: holder
    # Stages tune where the part is picked and placed; the heights stay as programmed (the z bounds make
    # any of them work), so BOBYQA models 2 parameters a stage instead of 3: 6-7 picks, not 8-9.
    stages:
      - {parameters: [container.grasp.x, container.grasp.y], goal: aligned}
      - {parameters: [container.insert.x, container.insert.y], goal: success}
    skills:
      - {skill: move_to, name: container_approach, frame: container, offset: [container.grasp.x, container.grasp.y, container.grasp.z], approach: 0.06, reaim: true}
      - {skill: gripper, name: container_close, command: close, force: 40}
      - {skill: move_to, name: container_above, frame: holder, offset: [container.insert.x, container.insert.y, container.insert.z]}
      # seated: the container's base 2 cm below the holder's opening; on its rim: at it. Checked on
      # the part (the TCP less the grasp height), so a higher or lower grasp does not change the verdict
      - {skill: tactile, name: container_insert, speed: 0.1, force_limit: 10, max_distance: 0.1,
         depth_check: {frame: holder, max_height: -0.008, of: part}}
      - {skill: gripper, name: container_release, command: open}
      - {skill: move_to, name: container_retreat, frame: tcp, offset: [0.0, 0.0, 0.05]}
  - name: place_hexagon
    object: hexagon
    target: container
    stages:
      - {parameters: [hexagon.grasp.x, hexagon.grasp.y], goal: aligned}
      - {parameters: [hexagon.insert.x, hexagon.insert.y], goal: success}
    skills:
      - {skill: move_to, name: hexagon_approach, frame: hexagon, offset: [hexagon.grasp.x, hexagon.grasp.y, hexagon.grasp.z], approach: 0.06, reaim: true}
      - {skill: gripper, name: hexagon_close, command: close, force: 40}
      - {skill: move_to, name: hexagon_above, frame: container, offset: [hexagon.insert.x, hexagon.insert.y, hexagon.insert.z]}
      # seated: the hexagon's base on the container's floor, 5 mm above the container's base; on its rim: 42 mm
      - {skill: tactile, name: hexagon_insert, speed: 0.1, force_limit: 10, max_distance: 0.1,
         depth_check: {frame: container, max_height: 0.02, of: part}}
      - {skill: gripper, name: hexagon_release, command: open}
      - {skill: move_to, name: hexagon_retreat, frame: tcp, offset: [0.0, 0.0, 0.05]}
  - name: close_lid
    object: lid
    target: container
    fit: over                  # the lid's cavity goes over the container
    success: {seat_height: 0.034}   # its rim 8 mm below the container's top: it rests on the hexagon
    stages:
      - {parameters: [lid.grasp.x, lid.grasp.y], goal: aligned}
      - {parameters: [lid.insert.x, lid.insert.y], goal: success}
    skills:
      - {skill: move_to, name: lid_approach, frame: lid, offset: [lid.grasp.x, lid.grasp.y, lid.grasp.z], approach: 0.06, reaim: true}
      - {skill: gripper, name: lid_close, command: close, force: 40}
      - {skill: move_to, name: lid_above, frame: container, offset: [lid.insert.x, lid.insert.y, lid.insert.z]}
      # closed: the lid's rim 34 mm above the container's base; on its top edge: 42 mm
      - {skill: tactile, name: lid_insert, speed: 0.1, force_limit: 10, max_distance: 0.1,
         depth_check: {frame: container, max_height: 0.038, of: part}}
      - {skill: gripper, name: lid_release, command: open}
      - {skill: move_to, name: lid_retreat, frame: tcp, offset: [0.0, 0.0, 0.05]}

scenario:
  vision_object: container     # a bare --vision-error X,Y is the container's
  vision_error: 0.005          # each part's detected pose off by up to 5 mm per axis
  vision_objects: [container, hexagon, lid]
  programming_error:           # programmed defaults = defaults + U(-e, e), as peg-in-hole's
    container.grasp.x: 0.015
    container.grasp.y: 0.015
    container.grasp.z: 0.01
    container.insert.x: 0.01
    container.insert.y: 0.01
    container.insert.z: 0.02
    hexagon.grasp.x: 0.015
    hexagon.grasp.y: 0.015
    hexagon.grasp.z: 0.01
    hexagon.insert.x: 0.01
    hexagon.insert.y: 0.01
    hexagon.insert.z: 0.02
    lid.grasp.x: 0.015
    lid.grasp.y: 0.015
    lid.grasp.z: 0.01
    lid.insert.x: 0.01
    lid.insert.y: 0.01
    lid.insert.z: 0.02

# The insertion of each part with a perfect grasp (and the earlier actions perfect), over 3 cm of
# offsets 1 mm apart (the 5 mm localization error plus the programming error). The holder is fixed:
# its offsets move it; the container is placed by action 1, so its targets' offsets are commanded.
forces:
  phases:
    container_insertion: [container_insert]
    hexagon_insertion: [hexagon_insert]
    lid_insertion: [lid_insert]
    container_grasp: [container_approach, container_close, container_above]
  length: 64
  recordings:
    container-insertion:
      action: insert_container
      axes: [{parameter: container.insert.x, object: holder, axis: x}, {parameter: container.insert.y, object: holder, axis: y}]
      phases: [container_insertion]
      points: 30
      span: 0.03
    hexagon-insertion:
      action: place_hexagon
      axes: [{parameter: hexagon.insert.x, axis: x}, {parameter: hexagon.insert.y, axis: y}]
      phases: [hexagon_insertion]
      points: 30
      span: 0.03
      errors: [container]
    lid-insertion:
      action: close_lid
      axes: [{parameter: lid.insert.x, axis: x}, {parameter: lid.insert.y, axis: y}]
      phases: [lid_insertion]
      points: 30
      span: 0.03
      errors: [container]
    container-grasp:           # the flat-face question: is the grasp position visible in its forces?
      action: insert_container
      axes: [{parameter: container.grasp.x, object: container, axis: x}, {parameter: container.grasp.y, object: container, axis: y}]
      phases: [container_grasp]
      points: 30
      span: 0.03

camera:
  target: [0.48, 0.06, 0.03]
  distance: 0.5
  yaw: 45.0
  pitch: -40.0
