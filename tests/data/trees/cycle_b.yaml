root:
  selector:
    children:
      - Stop: {}
      - subtree: {file: cycle_a.yaml}
