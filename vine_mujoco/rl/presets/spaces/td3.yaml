# Search space of the TD3 presets: a preset key path -> {low, high[, log, step]} or {choices}.
algorithm.kwargs.learning_rate: {low: 1.0e-5, high: 1.0e-3, log: true}
algorithm.kwargs.gamma: {choices: [0.95, 0.98, 0.99, 0.995]}
algorithm.kwargs.batch_size: {choices: [64, 128, 256, 512]}
algorithm.kwargs.tau: {choices: [0.001, 0.005, 0.01, 0.02]}
algorithm.kwargs.train_freq: {choices: [1, 2, 4, 8]}
algorithm.action_noise: {low: 0.05, high: 0.5}
