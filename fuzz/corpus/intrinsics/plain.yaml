{width: 848, height: 480, fx: 424.2, fy: 424.2, cx: 423.4, cy: 240}
