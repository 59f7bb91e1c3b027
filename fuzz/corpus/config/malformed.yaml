schema: 1
robot: {urdf: x.urdf
task: [1, 2
