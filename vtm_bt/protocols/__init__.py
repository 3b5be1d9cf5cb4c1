"""The wire protocols the robot drivers speak and the simulator's servers serve: ARCOS for the
Pioneer (packet framing, checksums, command numbers, the SIP layout) and NAOqi for the Nao
(ALMemory keys, joint names, camera, resolution and colour-space indices). Each module holds
what both sides of one protocol share, as the protocol defines it; the drivers
(vtm_bt.drivers) and the servers (vtm_bt.serve) import from here, and neither side imports
the other.
"""
