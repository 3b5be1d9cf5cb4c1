<root BTCPP_format="4">
  <BehaviorTree ID="main">
    <Sequence>
      <Stop/>
  </BehaviorTree>
</root>
