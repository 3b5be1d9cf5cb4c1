<?xml version="1.0" encoding="UTF-8"?>
<!-- nav.yaml as BehaviorTree.CPP v4 XML (Groot 2) -->
<root BTCPP_format="4" main_tree_to_execute="nav" embodiment="nao">
  <BehaviorTree ID="nav">
    <ReactiveFallback name="Navigate">
      <SubTree ID="Arrived"/>
      <ObstacleAvoid range="0.5"/>
      <RetryUntilSuccessful name="Keep trying" num_attempts="3">
        <Sequence name="Visual step">
          <Action ID="LookAround"/>
          <Detect min_matches="7"/>
          <Timeout msec="2500">
            <StepForward/>
          </Timeout>
        </Sequence>
      </RetryUntilSuccessful>
    </ReactiveFallback>
  </BehaviorTree>
  <BehaviorTree ID="Arrived">
    <ReactiveSequence name="Arrived">
      <Condition ID="AtTarget"/>
      <Stop/>
    </ReactiveSequence>
  </BehaviorTree>
  <TreeNodesModel>
    <Action ID="ObstacleAvoid"><input_port name="range"/></Action>
  </TreeNodesModel>
</root>
