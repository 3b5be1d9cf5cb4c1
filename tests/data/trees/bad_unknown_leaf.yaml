embodiment: nao
root:
  sequence:
    children:
      - Detekt: {min_matches: 7}
