# tests for app/ (the stereonav binary)
