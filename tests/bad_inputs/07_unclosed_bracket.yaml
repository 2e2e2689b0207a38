joint: [1, 2
control: {}
