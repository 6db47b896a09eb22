"""The task-model encoder (paper Sec. IV): recordings → demonstrations → task models.

* :mod:`~lfo_bt.encoder.recording` — the reader protocol and the shared gap repair;
* :mod:`~lfo_bt.encoder.posture` — per-frame 26-direction arm postures;
* :mod:`~lfo_bt.encoder.grasp` — ``GraspDetector`` (grasp & release, focus of attention);
* :mod:`~lfo_bt.encoder.tasks` — ``TaskDetector`` (verbs → sequence, disambiguated by fit);
* :mod:`~lfo_bt.encoder.skills` — ``SkillParameterFinder`` (the task plugins' daemons);
* :mod:`~lfo_bt.encoder.pipeline` — ``encode_demonstration``, the three in a row.

The synthetic demonstrator that tests it lives apart, in :mod:`lfo_bt.synth`.

Submodules are imported on use, so reading a recording does not load the plugin registry.
"""
