# yaml-language-server: $schema=../task_spec.schema.json
# The Panda at a table: it picks the bottle, pours it into the glass and stands it in the
# region on the right.
name: pick_pour_place
description: Pick the bottle, pour it into the glass, place it on the right.
robot: panda
start: ready

objects:
  - name: table
    shape: {type: box, size: [0.6, 1.2, 0.2]}
    pose: {xyz: [0.5, 0.0, 0.1]}
    color: brown
    role: support
  - name: bottle
    shape: {type: cylinder, radius: 0.035, length: 0.2}
    pose: {on: table, xy: [0.45, -0.3]}
    color: blue
    movable: true
    mass: 0.5
    friction: 0.8
    role: container
    holds: liquid
    liquid: {particles: 30, radius: 0.006}
  - name: glass
    shape: {type: cylinder, radius: 0.04, length: 0.1}
    pose: {on: table, xy: [0.55, 0.0]}
    color: glass
    role: container

grasps:
  bottle:
    # From the side at its middle (the tool point 4 mm short of its axis), approaching along
    # (1, 1, 0)/sqrt(2), the hand's x axis up: the hand stays clear of the mouth when it
    # pours, the bottle's centre of mass is between the pads (no torque about the finger
    # axis), and the wrist has room for the 100 deg tilt. The database's top grasps put the
    # hand over the mouth (docs/replay.md).
    use: instead
    frames:
      - {xyz: [-0.0028, -0.0028, 0.0], rpy: [0.0, -1.5707963, -2.3561945]}

regions:
  - name: right_region
    support: table
    center: [0.45, 0.3]
    size: [0.1, 0.1]

goal:
  - poured(bottle, glass)
  - on(bottle, right_region)

planning:
  solutions: 1
  timeout: 60
  seed: 0
  actions:
    # One yaw at the pour pose: the bottle keeps the yaw it had on the table, so the transfer
    # does not swing the hand round (and spill); 4 IK solutions to find one whose wrist has
    # room for the tilt.
    pour: {yaws: 1, ik_solutions: 4}
    pick: {ik_solutions: 1}
