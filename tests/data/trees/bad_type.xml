<root BTCPP_format="4">
  <BehaviorTree ID="main">
    <ReactiveSequence>
      <Stop/>
      <ObstacleAvoid range="far"/>
    </ReactiveSequence>
  </BehaviorTree>
</root>
