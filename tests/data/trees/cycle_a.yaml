embodiment: nao
root:
  sequence:
    children:
      - subtree: {file: cycle_b.yaml}
