embodiment: nao
root:
  sequence:
    children:
      - inverter:
          name: Not arrived
