embodiment: nao
root:
  selecter:
    children:
      - Stop: {}
