# Learned skill (paper §4.6, §5.2.1): carry the held object into the target zone, upright.
operator:
  name: place
  parameters: {obj: item, loc1: location, loc2: location}
  precondition: ["holding(?obj)", "at(robot, ?loc1)", "reachable(?loc1, ?loc2)"]
  prec_op: ["near(?loc1, ?loc2)"]
  add: ["at(robot, ?loc2)"]
  delete: ["at(robot, ?loc1)"]
implementation:
  kind: learned
  trained: false
  observation_layout: place
