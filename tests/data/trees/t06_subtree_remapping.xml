<?xml version="1.0" encoding="UTF-8"?>
<!-- BT.CPP's tutorial 6 (examples/t06_subtree_port_remapping.cpp): SubTree ports. The
     tutorial's script writes move_goal='1;2;3': in BT.CPP the entry exists by then, created
     empty when MoveBase's typed goal port was wired at tree creation; vtm-bt creates an entry
     when it is first written, so the script creates it with ':='. -->
<root BTCPP_format="4" main_tree_to_execute="MainTree">
  <BehaviorTree ID="MainTree">
    <Sequence>
      <Script code=" move_goal:='1;2;3' "/>
      <SubTree ID="MoveRobot" target="{move_goal}" result="{move_result}"/>
      <Say message="{move_result}"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="MoveRobot">
    <Fallback>
      <Sequence>
        <MoveBase goal="{target}"/>
        <Script code=" result:='goal reached' "/>
      </Sequence>
      <ForceFailure>
        <Script code=" result:='error' "/>
      </ForceFailure>
    </Fallback>
  </BehaviorTree>
</root>
