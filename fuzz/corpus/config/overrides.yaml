#set planner.params.max_time_s=2.0
#set task.goal=[0, 0, 0, -1, 0, 1, 0]
#set collision.params.padding_m=.nan
schema: 1
seed: 3
planner: {plugin: direct, params: {steps: 10}}
task: {start: ready, goal: [0.1, 0.2, 0.3, -1.0, 0.0, 1.0, 0.5]}
anchors: &a {x: 1, y: [1, 2, "three"], z: ~}
copy: *a
merged: {<<: *a, w: 'q'}
