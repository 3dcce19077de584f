task:
  name: grasp
  max_steps: 400
  grasp_types:
  - top
  reward_grasp: 0.5
  reward_lift: 1.0
  lift_height: 0.026
  top_max_tilt_deg: 30.0
  side_max_tilt_deg: 30.0
  side_centre_offset: null
  side_centre_floor: 0.016
  type_at_closing: false
  side_closing_max_tilt_deg: null
  lift_upright_max_deg: null
  reward_place: 0.1
  n_place: 10
  zone_distance: 0.2
  zone_radius: 0.02
  zone_tolerance: 0.01
  zone_max_height: 0.15
  upright_max_deg: 10.0
  place_shaping: 0.0
  hold_grip: false
  push_diameter:
  - 0.06
  - 0.08
  push_distance:
  - 0.08
  - 0.15
  n_push: 10
  reward_push: 0.1
  push_shaping: 5.0
  push_aim_shaping: 0.0
  push_tip_deg: 30.0
  push_lift_limit: 0.01
  grasp_states: data/grasp_states/scripted
  stage_phases: {}
  stage_init_from: {}
  grasp_policy: null
stage:
  name: embodiment
  object_height:
  - 0.03
  - 0.14
  phases:
  - name: critic_warmup
    frames: 192000
    lr: 0.0001
    gail: false
    bc: false
    actor: false
  - name: ppo_bc_top_links
    frames: 1200000
    lr: 3.0e-05
    gail: false
    bc: true
    actor: true
  lessons: []
  focus:
    object_height:
    - 0.11
    - 0.14
    fraction: 0.5
    grasp_types:
    - top
  init_from: skills/starts/grasp_and_lift_floating
env:
  physics:
    timestep: 0.005
    control_timestep: 0.05
    impratio: 50.0
    pad_friction: 1.0
    finger_kp: 2000.0
    finger_force: 60.0
    finger_timeconst: 0.328
  action:
    max_translation: 0.005
    max_rotation_deg: 1.0
  world:
    gripper_low:
    - -0.15
    - -0.03
    - 0.15
    gripper_high:
    - 0.15
    - 0.03
    - 0.38
    spawn_clearance: 0.01
    overhead_fraction: 0.5
    overhead_clearance:
    - 0.05
    - 0.12
    overhead_radius: 0.06
    object_low:
    - -0.3
    - -0.1485
    object_high:
    - 0.3
    - 0.1485
    region_low:
    - -0.45
    - -0.3
    - 0.0
    region_high:
    - 0.45
    - 0.3
    - 0.5
    region_margin: 0.03
    object_diameter:
    - 0.03
    - 0.04
    object_box_fraction: 0.0
    object_mass:
    - 0.5
    - 1.0
    object_friction: 0.6
    rim_fraction: 0.0
    rim_height:
    - 0.02
    - 0.035
    rim_distance:
    - 0.1
    - 0.2
    own_body_papers_world: true
    tabletop_objects:
    - wine_glass
    - water_bottle
    tabletop_fraction: 0.5
  grasp_signal:
    force_threshold: 5.0
    release_patience: 3
  embodiment:
    enabled: true
    pad_half_width:
    - 0.008
    - 0.0125
    pad_half_length:
    - 0.008
    - 0.02
    palm_half_x:
    - 0.045
    - 0.11
    palm_half_y:
    - 0.02
    - 0.04
    depth_margin:
    - 0.002
    - 0.04
    pad_friction:
    - 0.6
    - 1.2
    finger_force:
    - 35.0
    - 80.0
    hand_mass:
    - 0.6
    - 1.6
    weld_timeconst:
    - 0.005
    - 0.03
    wrist_radius:
    - 0.03
    - 0.07
    wrist_length:
    - 0.04
    - 0.1
    finger_travel:
    - 0.025
    - 0.045
    link_inset:
    - 0.0
    - 0.02
    link_gap:
    - 0.005
    - 0.02
    point_pad_fraction: 0.3
    coupled_fraction: 0.75
    training_fraction: 0.5
  velocity: decision_mean
  observe_hand: true
render:
  width: 640
  height: 480
  camera: front
demos:
  'n': 50
  operator: scripted
  out: null
  top_fraction: 0.5
  keep_failures: false
  append: false
  max_attempts: null
  style:
    speed: 0.0045
    speed_jitter: 0.2
    pose_noise: 0.0005
    pause_prob: 0.01
    pause_len:
    - 2
    - 8
    hold_after_grasp: 3
  teleop:
    width: 1024
    height: 720
    camera: front
    lead: 0.02
    banner_seconds: 1.5
    real_time: true
algo:
  ppo:
    clip: 0.2
    clip_final: 0.1
    entropy: 0.005
    entropy_final: 1.0e-05
    gamma: 0.99
    lmbda: 0.95
    epochs: 3
    minibatch: 512
    critic_coeff: 0.5
    lr_final: 1.0e-10
    hidden:
    - 512
    - 512
    - 512
    init_log_std: -1.0
  gail:
    strength: 0.025
    lr: 0.0003
    hidden:
    - 128
    - 128
    gp_lambda: 10.0
  bc:
    strength: 1.0
    minibatch: 512
    epochs: 3
    batches_per_update: 0
  demos: /work/runs/demos_dm
  update_dtype: auto
collector:
  backend: local
  num_envs: 16
  workers: 2
  frames_per_batch: 16000
  max_grad_norm: 0.0
  ray:
    address: null
    collectors: 2
    cpus_per_collector: 1.0
    connect_timeout_s: 15.0
logger:
  progress: true
  checkpoint_every: 1
  snapshot_every: 16
preset:
  name: default
  phase_frames: null
  max_phase_frames: null
resume: false
overwrite: false
init_from: skills/grasp_and_lift/top
seed: 16
num_envs: 1
recipe:
  name: null
  skill: null
  grasp_skill: '{out}/grasp_and_lift'
  chain: []
  select_episodes: 200
  select_seeds: 2
  select_first_seed: 100
  select_grasp_types:
  - top
  - side
  evaluate_episodes: 200
  evaluate_seeds: 5
  max_grasp_states: null
  max_demos: null
out: null
