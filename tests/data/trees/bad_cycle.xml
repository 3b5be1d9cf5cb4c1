<root BTCPP_format="4" main_tree_to_execute="main">
  <BehaviorTree ID="main">
    <SubTree ID="A"/>
  </BehaviorTree>
  <BehaviorTree ID="A">
    <Sequence>
      <Stop/>
      <SubTree ID="main"/>
    </Sequence>
  </BehaviorTree>
</root>
