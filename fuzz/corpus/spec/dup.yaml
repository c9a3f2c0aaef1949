name: a
name: b
seeds: [1]
