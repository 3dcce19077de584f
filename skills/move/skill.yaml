# Predefined primitive (paper §5.2.1): move the end effector between locations.
operator:
  name: move
  parameters: {loc1: location, loc2: location}
  precondition: ["at(robot, ?loc1)", "reachable(?loc1, ?loc2)"]
  add: ["at(robot, ?loc2)"]
  delete: ["at(robot, ?loc1)"]
implementation:
  kind: primitive
  callable: vdemo.planning.primitives:move
