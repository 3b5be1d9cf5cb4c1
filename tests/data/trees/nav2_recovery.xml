<?xml version="1.0" encoding="UTF-8"?>
<!-- Nav2's navigate_w_replanning_and_recovery.xml, shortened: replan at 2 Hz while following
     the path; when that fails, one recovery after the other (a SubTree), then try again. -->
<root BTCPP_format="4" main_tree_to_execute="NavigateWithRecovery">
  <BehaviorTree ID="NavigateWithRecovery">
    <RecoveryNode number_of_retries="2" name="NavigateRecovery">
      <PipelineSequence name="NavigateWithReplanning">
        <RateController hz="2.0">
          <ComputePath/>
        </RateController>
        <FollowPath/>
      </PipelineSequence>
      <SubTree ID="Recoveries"/>
    </RecoveryNode>
  </BehaviorTree>
  <BehaviorTree ID="Recoveries">
    <RoundRobin name="RecoveryActions">
      <ClearCostmap/>
      <Spin/>
      <Wait/>
    </RoundRobin>
  </BehaviorTree>
</root>
