name: l
seeds: [3, 5, 7]
