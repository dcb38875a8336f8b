a: 3
b: 4
c: true
d: text
e: [1, 2, 3]
f: y
g: {h: 1.5}
k:
  - {x: 1}
  - {x: 2}
