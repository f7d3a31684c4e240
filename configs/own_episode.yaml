# An --env file (EnvConfig fields) that ends each episode with its own ship: the other ships stop when the own
# ship reaches its goal, collides, grounds or times out, instead of sailing on until each has ended.
episode_end: own
