g:
  h: {i: 3}
k: 5
