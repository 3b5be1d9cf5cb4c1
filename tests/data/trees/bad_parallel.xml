<root BTCPP_format="4">
  <BehaviorTree ID="main">
    <Parallel success_count="1" failure_count="2">
      <Stop/>
      <AtTarget/>
    </Parallel>
  </BehaviorTree>
</root>
