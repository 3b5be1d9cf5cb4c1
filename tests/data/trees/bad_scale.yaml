embodiment: nao
root:
  sequence:
    children:
      - Stop: {}
      - EstimateLocation:
          scale: lin
