"""The paper's model: worlds and features, feedback, planning (Algorithm 1), learning, metrics, teachers, abstraction, the episode step."""
