# Inlined by nav.yaml; its blackboard is merged under nav.yaml's (nav.yaml wins).
name: arrived
embodiment: pioneer
blackboard:
  /nav/path: ignored
  /nav/arrive_radius: 0.3
root:
  sequence:
    name: Arrived
    children:
      - AtTarget: {}
      - Stop: {}
