‰PNG

ÿØÿà garbage Ã(
