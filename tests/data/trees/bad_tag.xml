<root BTCPP_format="4">
  <BehaviorTree ID="main">
    <ReactiveFalback>
      <Stop/>
    </ReactiveFalback>
  </BehaviorTree>
</root>
