"""BehaviorTree.CPP 4's built-in nodes on py_trees, with BT.CPP's semantics (BT.CPP 4.10).

Where a py_trees class behaves exactly as the BT.CPP node, it is used: ``Sequence`` and
``ReactiveSequence`` are ``py_trees.composites.Sequence`` (memory true / false),
``KeepRunningUntilFailure`` is ``py_trees.decorators.Repeat(num_success=-1)``,
``AlwaysSuccess`` / ``AlwaysFailure`` are ``py_trees.behaviours.Success`` / ``Failure``, and
``Inverter`` / ``ForceSuccess`` / ``ForceFailure`` subclass py_trees' Inverter /
FailureIsSuccess / SuccessIsFailure, adding only SKIPPED. Every other built-in is a class here
(``controls``, ``decorators``, ``actions``), written from the BT.CPP source to its semantics;
the table that maps the file formats onto them is ``vtm_bt.trees.spec.KINDS``.

**SKIPPED.** BT.CPP 4 has a fifth status, SKIPPED ("not executed"), which py_trees' Status
lacks. A node whose tick ends SKIPPED (``_skipIf``, ``_while``, RunOnce after its run, a
Precondition or loop whose ``else`` / ``if_empty`` says so, a parent all of whose children
were skipped, ...) reports **SUCCESS** to py_trees, with the flag ``bt_skipped`` set and the
feedback message "skipped" (:func:`base.mark`); :func:`base.skipped` reads it back. The
BT.CPP-semantics parents here ask ``skipped(child)`` and do what BT.CPP does with SKIPPED:
Sequence-like and Fallback-like nodes move past the child, and are SKIPPED themselves when all
their children were; Parallel counts a skipped child as neither success nor failure (but, with
a negative ``success_count``, towards success) and ticks it again; decorators pass it up
(Retry, Repeat, RunOnce, Switch, ...) or, as in BT.CPP, keep RUNNING (KeepRunningUntilFailure,
the loops). py_trees' own Sequence gets BT.CPP's rule without a class of its own: a Sequence
that succeeded with every child skipped counts as skipped. py_trees' other nodes (the YAML
dialect's ``selector``, ``parallel``, ``retry``, ...) know nothing of SKIPPED and see a
skipped child as the SUCCESS it reports. A skipped node is not RUNNING, so the next tick starts
it afresh, as BT.CPP's skipped nodes, which stay IDLE.

**Other statuses.** BT.CPP's IDLE is py_trees' INVALID; a BT.CPP node "halted" is a py_trees
node stopped with INVALID, and only RUNNING children are halted (as BT.CPP's ``haltChild``).
BT.CPP resets finished children to IDLE; here they keep their last status, which changes
nothing: a py_trees node ticked while not RUNNING starts again (``initialise()``), and that is
where these classes reset what BT.CPP resets on halt or completion.

**Loops within one tick.** Repeat and RetryUntilSuccessful tick a child that finishes at once
again in the same tick, as BT.CPP's node loop does (``RepeatTestA``: three cycles in one
``executeTick``). Inside a BT.CPP ``Tree`` the node instead returns RUNNING with a wake-up
signal after each such iteration and ``Tree::tickOnce()`` re-ticks the root at once, so the
child is ticked as often within one ``tickOnce`` - but there the rest of the tree is re-ticked
between iterations, here it is not. AsyncSequence / AsyncFallback return RUNNING after each
child that finished at once, and go on at vtm-bt's next tick (one tick period later; BT.CPP's
``tickOnce`` re-ticks at once): that is what makes them interruptible between children.
SequenceWithMemory goes on within the tick, as Sequence does.

**The robot's clock.** Delay, Timeout and Sleep (and the YAML ``timeout``) count seconds on the
robot's clock: ``setup(driver=...)``, which the runner calls, makes them read ``driver.now()``
(the simulator's simulated time); set up without a driver they read ``time.monotonic()``.
py_trees' own Timeout reads ``time.monotonic()``, so a simulated run that used it would depend
on the machine's load. BT.CPP's timers fire between ticks; here the time is compared at each
tick, so a Timeout fails, and a Delay ticks its child, at the first tick at or after the time.

**Scripts** (``vtm_bt.trees.scripting``) are parsed when the tree loads and run at the tick,
against the node's blackboard client; see ``ports`` for how BT.CPP's blackboard names map onto
vtm-bt's keys (and the blackboard scope of each SubTree, ``decorators.SubTree``), and
``conditions`` for the pre- and post-condition attributes.

**Nav2's control nodes** (``nav2``: PipelineSequence, RecoveryNode, RoundRobin,
RateController) are not BT.CPP built-ins but follow the same conventions, with Nav2's
semantics.
"""
