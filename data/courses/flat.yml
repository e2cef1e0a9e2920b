# Flat ground and a straight path: the baseline course.
name: flat
description: flat ground, a straight 12 m path
friction: 0.8
bounds: {x: [-2, 14], y: [-3, 3]}
path: [[0, 0], [12, 0]]
elements: []
