# Pick-and-place domain (paper §5.2.1, §5.3.2). Operators come from the skill repository
# (skills/*/skill.yaml): pickUp and place (learned), move and release (predefined).
# Locations are symbols; front_of/left_of/right_of(l, l2) say that l2 is the front/left/right
# approach location of l (the paper's derived locations front(l), left(l), right(l)).
name: pick_and_place
types:                    # type: parent type (null for a root type)
  location: null
  thing: null
  agent: thing
  item: thing
  grasp_mode: null
  direction: null
constants:                # constant: type
  robot: agent
  top: grasp_mode
  side: grasp_mode
  lat: grasp_mode
  left: direction
  right: direction
  front: direction
predicates:               # predicate: argument types
  at: [thing, location]
  free: [location]
  movable: [item]
  holding: [item]
  reachable: [location, location]
  near: [location, location]
  front_free: [item]
  left_free: [item]
  right_free: [item]
  front_of: [location, location]
  left_of: [location, location]
  right_of: [location, location]
  graspable: [item]       # no wider than the grasp skill's hand opens in training
  pushable: [item]        # too wide to grasp, and of the widths the push skill learned
  push_to: [item, location]  # a trained push distance away, its path free
tasks:                    # compound task: typed parameters
  pick_and_place: {obj: item, mode: grasp_mode, loc: location}
  take: {obj: item, mode: grasp_mode}
  leave: {obj: item, loc: location}
methods:                  # tried in this order
  m_pick_and_place:
    task: "pick_and_place(?obj, ?mode, ?loc)"
    parameters: {obj: item, mode: grasp_mode, loc: location}
    precondition: []
    subtasks: ["take(?obj, ?mode)", "leave(?obj, ?loc)"]
  m_take_held:              # already in the hand (a replan after a failed move or place)
    task: "take(?obj, ?mode)"
    parameters: {obj: item, mode: grasp_mode}
    precondition: ["holding(?obj)"]
    subtasks: []
  m_take_left:
    task: "take(?obj, ?mode)"
    parameters: {obj: item, mode: grasp_mode, loc1: location, loc2: location, lside: location}
    precondition: ["?mode = lat", "movable(?obj)", "graspable(?obj)", "left_free(?obj)", "at(robot, ?loc1)", "at(?obj, ?loc2)", "left_of(?loc2, ?lside)"]
    subtasks: ["move(?loc1, ?lside)", "pickUp(side, ?obj)"]
  m_take_right:
    task: "take(?obj, ?mode)"
    parameters: {obj: item, mode: grasp_mode, loc1: location, loc2: location, rside: location}
    precondition: ["?mode = lat", "movable(?obj)", "graspable(?obj)", "right_free(?obj)", "at(robot, ?loc1)", "at(?obj, ?loc2)", "right_of(?loc2, ?rside)"]
    subtasks: ["move(?loc1, ?rside)", "pickUp(side, ?obj)"]
  m_take_top:
    task: "take(?obj, ?mode)"
    parameters: {obj: item, mode: grasp_mode, loc1: location, loc2: location, fside: location}
    precondition: ["?mode = top", "movable(?obj)", "graspable(?obj)", "front_free(?obj)", "at(robot, ?loc1)", "at(?obj, ?loc2)", "front_of(?loc2, ?fside)"]
    subtasks: ["move(?loc1, ?fside)", "pickUp(top, ?obj)"]
  m_leave:
    task: "leave(?obj, ?loc)"
    parameters: {obj: item, loc: location, loc1: location, loc2: location}
    precondition: ["holding(?obj)", "at(robot, ?loc1)", "near(?loc2, ?loc)"]
    subtasks: ["move(?loc1, ?loc2)", "place(?obj, ?loc2, ?loc)", "release(?obj)"]
