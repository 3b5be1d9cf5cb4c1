<?xml version="1.0" encoding="UTF-8"?>
<!-- Included by ../main.xml; includes ../force.xml, relative to this file. -->
<root BTCPP_format="4">
  <include path="../force.xml"/>
  <BehaviorTree ID="DoorClosed">
    <Fallback>
      <OpenDoor/>
      <RetryUntilSuccessful num_attempts="5"><PickLock/></RetryUntilSuccessful>
      <SubTree ID="Force"/>
    </Fallback>
  </BehaviorTree>
</root>
