name: h
seeds: {count: 1000000000000, first: 1}
