<?xml version="1.0" encoding="UTF-8"?>
<!-- BT.CPP's tutorial 11 (examples/t11_groot_howto.cpp), less its Groot2 publisher: _autoremap
     with a port, a condition script inside the SubTree, and Groot's palette. -->
<root BTCPP_format="4" main_tree_to_execute="MainTree">
  <BehaviorTree ID="MainTree">
    <Sequence>
      <Script code="door_open:=false"/>
      <Fallback>
        <Inverter>
          <IsDoorClosed/>
        </Inverter>
        <SubTree ID="DoorClosed" _autoremap="true" door_open="{door_open}"/>
      </Fallback>
      <PassThroughDoor/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="DoorClosed">
    <Fallback name="tryOpen" _onSuccess="door_open:=true">
      <OpenDoor/>
      <RetryUntilSuccessful num_attempts="5">
        <PickLock/>
      </RetryUntilSuccessful>
      <SmashDoor/>
    </Fallback>
  </BehaviorTree>
  <TreeNodesModel>
    <Condition ID="IsDoorClosed"/>
    <Action ID="OpenDoor"/>
    <Action ID="PassThroughDoor"/>
    <Action ID="PickLock"/>
    <Condition ID="SmashDoor"/>
    <SubTree ID="DoorClosed">
      <inout_port name="door_open" default="{door_open}"/>
    </SubTree>
  </TreeNodesModel>
</root>
