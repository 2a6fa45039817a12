"""What each evolution task evolves, in one line (``ens3 tasks`` lists these without building a task,
some of whose signals take a second to synthesise)."""

SUMMARIES: dict[str, str] = {
    "auditory-lowpass": "evolve a low-pass filter for 48 kHz sound from the empty network (Fig. 5.1-5.3, fitness 5.1)",
    "evolved-advanced-auditory": (
        "re-optimise the advanced auditory network (Fig. 5.8a) for 2 kHz sensor data (Fig. 5.9, fitness 5.1)"
    ),
    "locomotion-wd06": (
        "evolve the oscillator and motor-neuron weights of AMOS-WD06's modular controller for fast straight walking"
    ),
    "obstacle-avoidance-wd02": (
        "evolve AMOS-WD02's antenna preprocessing (2 IR in, 2 out, symmetric, from empty), modular controller fixed"
    ),
    "sound-direction": (
        "evolve the sound-direction network from the MRC structure on filtered 2 kHz stereo (Fig. 5.11, fitness 5.3)"
    ),
    "sound-tropism-wd02": (
        "evolve AMOS-WD02's sound-direction stage in the loop: walk to the sound source and stop there"
    ),
    "tactile": (
        "evolve a touch detector for whisker bursts mixed with 100 Hz sound, from empty (Fig. 5.17, fitness 5.4)"
    ),
}
