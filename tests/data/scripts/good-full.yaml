# Every key of the schema with a value other than its default.
version: 1
solver:
  method: dls
  tolerance: 0.002
  max_iterations: 25
  damping: 0.2
  joint_limits: false
  stay_close: 0
frames: "1-200"
root:
  translate: [x, z]
  rotate: true
constraints:
  - name: left-foot-plant
    effector: lfoot
    chain: lfemur
    frames: "12-40, 60"
    pin: mean
    blend: 8
    weight: 2.5
  - name: reach
    effector: rhand
    chain: [rhumerus, rclavicle]
    point: [0.5, 0, -1]
    position: [12.0, 18.5, -3.0]
  - name: lift
    effector: lhand
    chain: lclavicle
    offset: [0, 2.0, 0]
    orientation: source
  - name: path
    effector: head
    chain: lowerback
    frames: [1, "5-9", 20]
    keys: [{frame: 1, position: [0, 20, 0]}, {position: [10, 20, 0], frame: 20}]
    interpolation: smooth
  - name: floor
    effector: ltoes
    chain: root
    above: -0.5
retarget:
  to: subject-b.asf
  map: {lfoot: LeftFoot, rfoot: RightFoot}
  root_scale: 0.9
  follow: [lhand, rhand]
  contacts:
    feet: [lfoot]
    floor: -1
    height: 0.5
    speed: 2
    min_frames: 6
