scene:
  object: {a: [1, 2]}
