<?xml version="1.0" encoding="UTF-8"?>
<!-- t05 with its DoorClosed tree in another file: <include> paths are relative to this file. -->
<root BTCPP_format="4" main_tree_to_execute="MainTree">
  <include path="sub/door.xml"/>
  <BehaviorTree ID="MainTree">
    <Sequence>
      <Fallback>
        <Inverter><IsDoorClosed/></Inverter>
        <SubTree ID="DoorClosed"/>
      </Fallback>
      <PassThroughDoor/>
    </Sequence>
  </BehaviorTree>
</root>
