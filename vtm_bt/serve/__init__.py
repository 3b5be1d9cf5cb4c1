"""The simulator served over real robot protocols (NAOqi for the Nao, ARCOS for the Pioneer)."""
