# The visual step as a reusable subtree: look, detect, estimate. Included by
# navigate_with_retry.yaml.
name: localise
embodiment: nao
root:
  sequence:
    name: Localise
    memory: true
    children:
      - LookAround: {}
      - Detect: {}
      - EstimateLocation: {}
