# Arrange domain (ours, issue 19): push objects too wide to grasp into target cells, one
# arrange(obj, cell) task each, in the order given. The push operator comes from
# skills/push/skill.yaml; the scene abstraction says where a push can take an object
# (push_to: a trained push distance away, its swept path free).
defaults:
  - pick_and_place
  - _self_

name: arrange
tasks:
  arrange: {obj: item, loc: location}
methods:
  m_arranged:                 # already there
    task: "arrange(?obj, ?loc)"
    parameters: {obj: item, loc: location}
    precondition: ["at(?obj, ?loc)"]
    subtasks: []
  m_arrange:
    task: "arrange(?obj, ?loc)"
    parameters: {obj: item, loc: location, r: location, from: location}
    precondition: ["at(robot, ?r)", "at(?obj, ?from)", "push_to(?obj, ?loc)", "free(?loc)"]
    subtasks: ["move(?r, ?from)", "push(?obj, ?from, ?loc)"]
