"""Robot drivers behind one protocol: the simulator, NAOqi (Nao) and ARCOS (Pioneer)."""
