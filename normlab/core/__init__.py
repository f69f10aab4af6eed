"""The paper's model: worlds and features, feedback, planning (Algorithm 1), learning, metrics, teachers (their R* and advantage), abstraction, the episode step, the experiment presets."""
