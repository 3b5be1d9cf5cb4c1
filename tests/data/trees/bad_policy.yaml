embodiment: nao
root:
  parallel:
    policy: success_on_al
    children:
      - Stop: {}
