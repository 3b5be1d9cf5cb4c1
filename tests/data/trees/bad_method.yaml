embodiment: nao
root:
  sequence:
    children:
      - Stop: {}
      - EstimateLocation:
          method: nearest
