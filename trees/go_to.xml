<?xml version="1.0" encoding="UTF-8"?>
<!-- The BehaviorTree.CPP 4 twin of go_to.yaml (written by vtm-bt tree export): go to a named
     place of a map of several paths (the run command's goal option). Both embodiments run it; the node
     models below carry the Nao's defaults, for Groot2's palette. -->
<root BTCPP_format="4" main_tree_to_execute="go-to" embodiment="nao">
    <BehaviorTree ID="go-to">
        <ReactiveFallback name="Go to" _kind="selector">
            <ReactiveSequence name="Arrived">
                <AtTarget />
                <Stop />
            </ReactiveSequence>
            <ObstacleAvoid />
            <Sequence name="Visual step">
                <LookAround />
                <Detect />
                <EstimateLocation prune="true" />
                <FollowRoute />
                <CorrectOrientation />
                <StepForward />
            </Sequence>
            <Explore />
        </ReactiveFallback>
    </BehaviorTree>
    <TreeNodesModel>
        <Action ID="AtTarget">
            <input_port name="confirm" type="int" default="2">target estimates needed in the streak.</input_port>
            <input_port name="min_shared" type="int" default="3">objects each confirming estimate must share with its location.</input_port>
            <input_port name="misses" type="int" default="0">consecutive non-target estimates that do not yet break the streak.</input_port>
            <input_port name="estimate" default="{/localisation/estimate}" />
            <input_port name="goal" default="{/nav/goal}" />
            <MetadataFields>
                <Metadata description="Succeeds once consecutive fresh target estimates put the robot at the target's centre." />
            </MetadataFields>
        </Action>
        <Action ID="CorrectOrientation">
            <input_port name="step" type="double" default="0.0" />
            <input_port name="dead_band" type="double" default="0.0" />
            <input_port name="max_turn" type="double" default="90.0" />
            <input_port name="method" type="std::string" default="eq4.9" />
            <input_port name="sharp_turn" type="double" default="0.0" />
            <input_port name="estimate" default="{/localisation/estimate}" />
            <MetadataFields>
                <Metadata description="Turn toward the heading stored at the estimated location (eq. 4.9)." />
            </MetadataFields>
        </Action>
        <Action ID="Detect">
            <input_port name="min_matches" type="int" default="7">verified matches a model needs to count as detected (thesis: 7, also 4).</input_port>
            <input_port name="verify" type="bool" default="true">check matches with a RANSAC homography (False: the thesis' unverified variant).</input_port>
            <input_port name="forget_after" type="double" default="0.0">a detection not seen again within this many seconds (driver clock) before the current look-around began is forgotten; 0 keeps only the current look-around.</input_port>
            <MetadataFields>
                <Metadata description="Match the look-around's frames against the object models, one frame per tick." />
            </MetadataFields>
        </Action>
        <Action ID="EstimateLocation">
            <input_port name="method" type="std::string" default="eq4.7">"eq4.7" (the thesis), "most-matches" or "bag-of-words".</input_port>
            <input_port name="prune" type="bool" default="true">use the search-space pruning of section 5.3.2.</input_port>
            <input_port name="properties" type="std::vector&lt;std::string&gt;" default="cov_x;cov_y;cov_xy;bearing">detection properties compared (default: the covariance entries; the embodiments may add the heading-free "bearing" residual).</input_port>
            <input_port name="scale" type="std::string" default="log">"log" (log-covariances, correlation; the default) or "raw" (the thesis' px^2).</input_port>
            <input_port name="min_shared" type="int" default="2">objects a location must share with the detections to be considered.</input_port>
            <input_port name="min_shared_fraction" type="double" default="0.5">a candidate must share at least this fraction of the objects that the best-sharing candidate shares.</input_port>
            <input_port name="min_coverage" type="double" default="0.3">fraction of the winner's stored objects that must be seen to keep the pruned chain.</input_port>
            <output_port name="estimate" default="{/localisation/estimate}" />
            <MetadataFields>
                <Metadata description="Nearest stored location to the current detections (eq. 4.7); fails without information." />
            </MetadataFields>
        </Action>
        <Action ID="Explore">
            <input_port name="turn" type="double" default="45.0" />
            <MetadataFields>
                <Metadata description="Nothing detected: turn in place by ``turn`` degrees to look elsewhere (section 5.2)." />
            </MetadataFields>
        </Action>
        <Action ID="FollowRoute">
            <input_port name="off_route" type="double" default="0.5">metres from the planned route beyond which an estimate is a re-plan.</input_port>
            <input_port name="estimate" default="{/localisation/estimate}" />
            <input_port name="goal" default="{/nav/goal}" />
            <MetadataFields>
                <Metadata description="The route from the estimated location to the goal place (/nav/goal) over the map's graph." />
            </MetadataFields>
        </Action>
        <Action ID="LookAround">
            <input_port name="yaws" type="std::vector&lt;double&gt;" default="-60.0;-30.0;0.0;30.0;60.0">head yaw of each column of views, degrees (CCW positive).</input_port>
            <input_port name="pitches" type="std::vector&lt;double&gt;" default="-10.0;10.0">head pitches tried at each yaw, degrees (up positive).</input_port>
            <MetadataFields>
                <Metadata description="Capture frames from every camera at each head view; RUNNING while the head moves." />
            </MetadataFields>
        </Action>
        <Action ID="ObstacleAvoid">
            <input_port name="range" type="double" default="0.4" />
            <input_port name="turn" type="double" default="45.0" />
            <input_port name="clearance" type="double" default="0.15" />
            <input_port name="back_off" type="double" default="0.1" />
            <input_port name="wait" type="double" default="4.0" />
            <input_port name="max_evasions" type="int" default="10" />
            <MetadataFields>
                <Metadata description="Evade when the robot walks toward something closer than ``range`` metres, or bumped." />
            </MetadataFields>
        </Action>
        <Action ID="StepForward">
            <input_port name="step" type="double" default="0.25" />
            <MetadataFields>
                <Metadata description="Walk ``step`` metres straight ahead (Nao 0.25, Pioneer 0.05); counts the steps." />
            </MetadataFields>
        </Action>
        <Action ID="Stop">
            <MetadataFields>
                <Metadata description="Stop all motion and record that the tree believes it has arrived." />
            </MetadataFields>
        </Action>
    </TreeNodesModel>
</root>
