# Search space of the DQN presets: a preset key path -> {low, high[, log, step]} or {choices}.
algorithm.kwargs.learning_rate: {low: 1.0e-5, high: 1.0e-3, log: true}
algorithm.kwargs.gamma: {choices: [0.95, 0.98, 0.99, 0.995]}
algorithm.kwargs.batch_size: {choices: [64, 128, 256]}
algorithm.kwargs.target_update_interval: {choices: [500, 1000, 2000, 5000]}
algorithm.kwargs.train_freq: {choices: [1, 4, 8]}
exploration.final: {low: 0.0, high: 0.1}
