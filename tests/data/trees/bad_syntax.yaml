embodiment: nao
root:
  sequence:
    children: [Stop: {}
