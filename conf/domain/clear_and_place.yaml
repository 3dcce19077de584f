# Clear-and-place domain (paper §5.4.2): pick-and-place plus clearing a side of the target.
# Blockers of a side are chained in removal order by the scene abstraction:
# next_blocker(o, d, b) names the next obstacle to remove from side d of o (``none`` when
# that side is clear) and after(o, d, b, b2) the one after b. The bookkeeping operators
# ``unblock*`` advance the chain (they move nothing; the runtime checks them against the
# re-read scene), so a removed obstacle stops blocking and the side's *_free fact appears
# once the last one is gone: plain STRIPS, no quantified effects.
defaults:
  - pick_and_place
  - _self_

name: clear_and_place
constants:
  none: item            # "no blocker": never movable, never anywhere
predicates:
  next_blocker: [item, direction, item]
  after: [item, direction, item, item]
  drop_zone: [location]
  push_out: [item, direction, item, location]   # pushing the blocker there clears the side
tasks:
  clear_and_place: {obj: item, loc: location}
  get: {obj: item, dir: direction}
  clear: {obj: item, dir: direction}
  advance: {obj: item, dir: direction, b: item}
  remove: {ob: item}
  drop: {ob: item}
  shove: {ob: item, loc: location}
operators:                # symbolic bookkeeping, no motion
  unblock:
    parameters: {obj: item, dir: direction, b: item}
    variables: {b2: item}
    precondition: ["next_blocker(?obj, ?dir, ?b)", "after(?obj, ?dir, ?b, ?b2)", "?b2 != none"]
    add: ["next_blocker(?obj, ?dir, ?b2)"]
    delete: ["next_blocker(?obj, ?dir, ?b)"]
  unblock_last_left:
    parameters: {obj: item, b: item}
    precondition: ["next_blocker(?obj, left, ?b)", "after(?obj, left, ?b, none)"]
    add: ["next_blocker(?obj, left, none)", "left_free(?obj)"]
    delete: ["next_blocker(?obj, left, ?b)"]
  unblock_last_right:
    parameters: {obj: item, b: item}
    precondition: ["next_blocker(?obj, right, ?b)", "after(?obj, right, ?b, none)"]
    add: ["next_blocker(?obj, right, none)", "right_free(?obj)"]
    delete: ["next_blocker(?obj, right, ?b)"]
  unblock_last_front:
    parameters: {obj: item, b: item}
    precondition: ["next_blocker(?obj, front, ?b)", "after(?obj, front, ?b, none)"]
    add: ["next_blocker(?obj, front, none)", "front_free(?obj)"]
    delete: ["next_blocker(?obj, front, ?b)"]
methods:
  m_clear_and_place_free_side:   # a side that is already free needs no clearing
    task: "clear_and_place(?obj, ?loc)"
    parameters: {obj: item, loc: location, dir: direction}
    precondition: ["movable(?obj)", "?dir != front", "next_blocker(?obj, ?dir, none)"]
    subtasks: ["get(?obj, ?dir)", "leave(?obj, ?loc)"]
  m_clear_and_place:
    task: "clear_and_place(?obj, ?loc)"
    parameters: {obj: item, loc: location, dir: direction}
    precondition: ["movable(?obj)", "?dir != front"]
    subtasks: ["get(?obj, ?dir)", "leave(?obj, ?loc)"]
  m_get:                        # take(obj, lat) picks the left or right method itself
    task: "get(?obj, ?dir)"
    parameters: {obj: item, dir: direction}
    precondition: []
    subtasks: ["clear(?obj, ?dir)", "take(?obj, lat)"]
  m_clear_done:
    task: "clear(?obj, ?dir)"
    parameters: {obj: item, dir: direction}
    precondition: ["next_blocker(?obj, ?dir, none)"]
    subtasks: []
  m_clear:                      # recursive: remove the next blocker, then clear again
    task: "clear(?obj, ?dir)"
    parameters: {obj: item, dir: direction, ob: item}
    precondition: ["next_blocker(?obj, ?dir, ?ob)", "movable(?ob)"]
    subtasks: ["remove(?ob)", "advance(?obj, ?dir, ?ob)", "clear(?obj, ?dir)"]
  m_clear_push:                 # a blocker too wide to grasp is pushed out of the corridor
    task: "clear(?obj, ?dir)"
    parameters: {obj: item, dir: direction, ob: item, l: location}
    precondition: ["next_blocker(?obj, ?dir, ?ob)", "pushable(?ob)", "push_out(?obj, ?dir, ?ob, ?l)"]
    subtasks: ["shove(?ob, ?l)", "advance(?obj, ?dir, ?ob)", "clear(?obj, ?dir)"]
  m_shove:
    task: "shove(?ob, ?loc)"
    parameters: {ob: item, loc: location, loc1: location, from: location}
    precondition: ["at(robot, ?loc1)", "at(?ob, ?from)"]
    subtasks: ["move(?loc1, ?from)", "push(?ob, ?from, ?loc)"]
  m_advance:
    task: "advance(?obj, ?dir, ?b)"
    parameters: {obj: item, dir: direction, b: item}
    precondition: []
    subtasks: ["unblock(?obj, ?dir, ?b)"]
  m_advance_last_left:
    task: "advance(?obj, ?dir, ?b)"
    parameters: {obj: item, dir: direction, b: item}
    precondition: ["?dir = left"]
    subtasks: ["unblock_last_left(?obj, ?b)"]
  m_advance_last_right:
    task: "advance(?obj, ?dir, ?b)"
    parameters: {obj: item, dir: direction, b: item}
    precondition: ["?dir = right"]
    subtasks: ["unblock_last_right(?obj, ?b)"]
  m_advance_last_front:
    task: "advance(?obj, ?dir, ?b)"
    parameters: {obj: item, dir: direction, b: item}
    precondition: ["?dir = front"]
    subtasks: ["unblock_last_front(?obj, ?b)"]
  m_remove:
    task: "remove(?ob)"
    parameters: {ob: item}
    precondition: []
    subtasks: ["take(?ob, top)", "drop(?ob)"]
  m_drop:
    task: "drop(?ob)"
    parameters: {ob: item, loc1: location, d: location}
    precondition: ["holding(?ob)", "at(robot, ?loc1)", "drop_zone(?d)"]
    subtasks: ["move(?loc1, ?d)", "release(?ob)"]
